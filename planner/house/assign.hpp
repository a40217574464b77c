#pragma once
/// Which line does which task of a house task list.
///
/// A line can do a task when its CAFEs can stand so that every crew member's arm reaches
/// the plant: the crew centre c on the line is the plant's x, moved just enough for the
/// whole crew to lie inside the travel range [lo, hi] (members at c + (i − (k−1)/2)·s),
/// and each member's distance to the plant, √((c + offset − x)² + (y − y_line)²), is at
/// most the arm reach — for a single CAFE with x inside the travel range that is
/// |y − y_line| ≤ reach. A task also needs a line with at least `crew` CAFEs.
///
/// Tasks only one line can do go to that line. A task two lines can do (their reach
/// bands overlap) goes, largest first, to the one whose work per CAFE stays lowest:
/// work = Σ duration × crew over the line's tasks. A task no line can do is unassigned,
/// with the reason (the nearest line and how far its arms fall short, the crew larger
/// than every line, the crew longer than the travel range).
#include <optional>
#include <string>
#include <vector>

#include "cafes/planner/house/house_tasks.hpp"

namespace cafes {

/// What the assignment needs to know of one line.
struct LineReach {
  double y_m = 0;
  int cafes = 0;
  double lo_m = 0, hi_m = 0;  ///< CAFE-centre travel range, m
  double reach_m = 0;         ///< arm reach, m
};

/// The lines of a house task list's design.
std::vector<LineReach> line_reaches(const HouseTasks& house);

/// Where the crew of `task` stands on `line` (its centre, m) when every member reaches
/// the plant; nullopt otherwise.
std::optional<double> crew_centre_m(const LineReach& line, const HouseTask& task);

/// The farthest any crew member's arm would have to reach from `line` (the crew placed
/// as in crew_centre_m), m; +inf when the crew does not fit the travel range.
double needed_reach_m(const LineReach& line, const HouseTask& task);

struct Unassigned {
  int task = 0;          ///< HouseTasks::tasks index
  std::string reason;
};

struct Assignment {
  std::vector<int> line;                  ///< per task: its line, −1 when unassigned
  std::vector<double> centre_m;           ///< per task: the crew centre on its line, m
  std::vector<std::vector<int>> tasks;    ///< per line: its tasks, in input order
  std::vector<double> work_s;             ///< per line: Σ duration × crew, s
  std::vector<Unassigned> unassigned;     ///< in input order
};

Assignment assign_tasks(const std::vector<LineReach>& lines, const std::vector<HouseTask>& tasks);

}  // namespace cafes
