// Fuzz target: the calibration's log readers and what `cafes calibrate --no-vertical` does with
// what they accept (the kinematic fit by Ipopt, the switch time; the vertical fit, which
// simulates the whole run, is left out), on the bundled go-and-stop scenario. An input is a pose
// log (motion-capture CSV or the JSON lines of `cafes twin --log`), optionally followed by a line
// "---" and a command log (the JSON lines of `cafes execute --log`).
#include <string>
#include <vector>

#include "cafes/control/calibration.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const cafes::Scenario scenario =
      cafes::load_scenario_file(cafes::fuzz::bundled("data/scenarios/paper-go-and-stop.json"));
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t cut = text.rfind("---\n", 0) == 0 ? 0 : text.find("\n---\n");
  const std::string poses = cut == std::string::npos ? text : text.substr(0, cut);
  const auto bytes = [](const std::string& s) { return reinterpret_cast<const std::uint8_t*>(s.data()); };
  const std::string poses_path = cafes::fuzz::input_file(bytes(poses), poses.size(), "poses.log");
  std::string commands_path;
  if (cut != std::string::npos) {
    const std::string commands = text.substr(cut + (cut == 0 ? 4 : 5));
    commands_path = cafes::fuzz::input_file(bytes(commands), commands.size(), "commands.jsonl");
  }
  cafes::fuzz::expect_answer([&] {
    const std::vector<cafes::control::PoseSample> samples = cafes::control::read_pose_log(poses_path);
    const std::vector<cafes::control::LoggedCommand> commands =
        commands_path.empty() ? std::vector<cafes::control::LoggedCommand>{} : cafes::control::read_command_log(commands_path);
    cafes::control::CalibrationOptions options;
    options.fit_vertical = false;
    cafes::control::calibrate(scenario, samples, commands, options);
  });
  return 0;
}
