#pragma once
/// Lower bounds on the makespan of every schedule of a compiled problem (internal to the
/// planner). Each function is a bound on its own — valid for any schedule the rules allow,
/// not only for the ones the search can produce — and is tested apart against exact optima
/// (tests/test_bounds.cpp). `strong_bounds` takes the largest.
///
/// The expensive ones take `floor_s`, a bound already known to be valid (0: none): work that
/// cannot raise the result above it is skipped and the result is at least `floor_s`. They poll
/// `stop` (empty: never) every few milliseconds; once it returns true they return what they
/// have proven so far — a weaker bound, never an invalid one.
///
/// Units: times s, positions m (CAFE centres along the cable).
#include <functional>
#include <vector>

#include "cafes/planner/motion/engine/problem.hpp"

namespace cafes::engine {

/// Polled by the expensive bounds: true = return the bound proven so far.
using BoundStop = std::function<bool()>;

/// Interval workload with unavoidable travel: for every interval of CAFEs a..c, the
/// member-time of the tasks only they can do, their ready times, and the time they must
/// spend moving to reach the positions only they can serve (the slots of visits and the pick
/// slots of carries) — every position that is not a start needs an arrival, a leg of at
/// least the switch time, unless the move of a carry or mirror that may involve one of them
/// ends there (one per member of each); where none may, also the CAFEs' ranges cover those
/// positions (together at least the hull minus the c − a largest gaps, at the strand speed)
/// — shared by those of the c − a + 1 CAFEs that work, each from its ready time on (a CAFE that
/// does nothing need not become ready: shared_finish_s).
double workload_bound(const Problem& p);

/// Interference: single-CAFE visits whose positions lie within a window narrower than
/// K × (least CAFE gap) are done by at most K CAFEs at a time (earliest head + member-time
/// / K + least tail). For K = 1 the dwells cannot overlap at all and between two of them
/// at distance d < g there is a lag of at least min(d, g − d)/v (the same CAFE travels d;
/// another CAFE standing g away must close the remaining g − d), so the window's dwells form
/// one machine with these setups: earliest head + Σ dwells + the least spanning tree of the
/// setups + least tail.
double interference_bound(const Problem& p, const Bounds& base, double floor_s = 0, const BoundStop& stop = {});

/// Window split: in a window of single-CAFE visits narrower than the least gap, one CAFE at a time
/// works, and while CAFE k works there the CAFEs below it can work only below the window and those
/// above only above it. Its work is done in segments (a position of the window, the CAFE serving
/// it); between two segments the window stands idle at least the setup (the same CAFE moving from
/// rest to rest, or the next CAFE closing the distance the two must keep), before the first at
/// least that segment's head (its tasks' heads, the CAFE's arrival, the others making room) and
/// after the last at least its tasks' least tail. For every pattern of segments that serves every
/// position, the makespan is at least the window's work plus the largest of: that idle time; the
/// side work left over for it, all CAFEs working the sides while it is idle (while it is served, the
/// CAFEs below the serving one do at most their number times the served time below the window,
/// those above likewise); each side's work left over for the CAFEs that can reach that side at all
/// (lo_m / hi_m), over their number. The patterns are enumerated up to a depth (as many segments,
/// up to six, as 10⁶ patterns allow), and a schedule with more segments is idle at least that many
/// setups. The least over the patterns, the largest over the windows (of at most three positions
/// and 96 segment kinds).
double window_split_bound(const Problem& p, const Bounds& base, double floor_s = 0, const BoundStop& stop = {});

/// Sequencing: for each CAFE, the tasks every eligible block of which includes it must be
/// done by it one after the other. Exact over all orders (dynamic programming over subsets)
/// when it has at most 14 such tasks: ready time and engage delay before the first move,
/// releases, heads, precedence, the tails; between two tasks the largest, over the CAFEs both
/// need, of the least move between their slots (from rest to rest with the short-move
/// manoeuvre; into or out of a mirror, which moves, the distance over the speed plus the
/// switch time when the CAFE must reverse). Otherwise its ready time, the processing and the
/// shortest walk through the positions.
double sequence_bound(const Problem& p, const Bounds& base, double floor_s = 0, const BoundStop& stop = {});

/// Drive capacity: with at most max_clamped CAFEs on the moving strands at a time, the
/// moving time every schedule needs (the carries' and mirrors' moves of all members and the
/// whole line's unavoidable travel) over max_clamped. 0 when the drive is unlimited.
double drive_bound(const Problem& p);

/// Assignment relaxation: the interference in time is dropped, not the order on the line. Every
/// CAFE sweeps a position range containing its start; each range lies at least the gap to the
/// right of the one before (left ends and right ends alike); every member's dwell is work at its
/// slot that a CAFE whose range covers it does (crews split, a carry's pick and place apart, its
/// move counted as motion); the members of a crew are neighbours, so their slots lie in the ranges
/// of neighbouring CAFEs. A CAFE's time is at least its ready time + the shortest walk covering
/// its range + its work (nothing when it stays at its start and does nothing). With the dwells
/// divisible, a sweep over the CAFEs decides each makespan
/// (the least by bisection), exactly when the range ends can be drawn from every work position and
/// start shifted by the gaps, and relaxed otherwise (range ends from the work positions, evenly
/// thinned to at most `max_pairs` pairs of ends over all CAFEs). For two CAFEs and single-CAFE
/// visits also exact over every split of the tasks (subset sums, the dwells rounded down to a
/// grid). The sweep runs once with the crews split (the range ends as above) and once with their
/// members in neighbouring ranges (the range ends the unthinned work positions and starts, when
/// they fit `max_pairs`); the largest of these. On `stop` the search keeps the makespan it has shown
/// infeasible (at least `floor_s`) and the subset sums are left out.
double assignment_bound(const Problem& p, double max_pairs = 4.0e6, double floor_s = 0, const BoundStop& stop = {});

/// The bounds in the order strong_bounds computes them, each the largest known after its step
/// (a step skips what cannot raise it).
struct BoundParts {
  double base_s = 0;          ///< lower_bounds(): reach, precedence chains, workload, density
  double workload_s = 0;
  double drive_s = 0;
  double interference_s = 0;
  double split_s = 0;
  double sequence_s = 0;
  double assignment_s = 0;
  double lower_bound_s = 0;   ///< the largest of them, up to the next point of optimum_grid_s (exact.hpp)
};

/// All the bounds above and their maximum, from `base` = lower_bounds(p); the cheap ones first,
/// each expensive one with the largest before it as its floor, all polling `stop`.
BoundParts strong_bounds(const Problem& p, const Bounds& base, const BoundStop& stop = {});

}  // namespace cafes::engine
