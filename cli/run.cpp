// Running the `cafes` application: the global options, "did you mean" for a misspelt
// subcommand or option, and the map from errors to exit codes:
//   0 success, 1 the answer is negative (infeasible, violations),
//   2 bad input or usage, 3 internal error (a bug: please report it),
//   130 stopped by a signal before anything was written.
#include <algorithm>
#include <iostream>
#include <new>
#include <sstream>

#include "cli/commands.hpp"
#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/plausible.hpp"
#include "cafes/core/spelling.hpp"

namespace cafes::cli {

namespace {

/// The subcommand named on the command line, or nullptr.
CLI::App* selected(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({})) {
    if (sub->parsed()) return sub;
  }
  return nullptr;
}

/// "; did you mean '--at'?" for a misspelt option of `sub` (or of the application).
std::string option_hint(CLI::App& app, const std::vector<std::string>& extras) {
  std::vector<std::string> names;
  for (CLI::App* a : {selected(app), &app}) {
    if (!a) continue;
    for (const CLI::Option* opt : a->get_options()) {
      for (const std::string& n : opt->get_lnames()) names.push_back("--" + n);
    }
  }
  for (const std::string& x : extras) {
    if (x.rfind("--", 0) != 0) continue;
    const std::string name = x.substr(0, x.find('='));
    if (const auto near = closest_match(name, names)) return "unknown option '" + name + "'; did you mean '" + *near + "'?";
  }
  return {};
}

}  // namespace

int run(CLI::App& app, Context& ctx, int argc, const char* const* argv) {
  set_strict(false);
  app.add_flag_callback(
      "--strict", [] { set_strict(true); },
      "implausible values (likely unit slips, e.g. --max-sag 13 for 13 mm) are errors (exit 2), not warnings");
  for (CLI::App* sub : app.get_subcommands({})) sub->fallthrough();  // global options may also follow the subcommand

  // A misspelt subcommand: the first word that is not an option.
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') continue;
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), word) != names.end()) break;
    std::cerr << "error: unknown command '" << word << "'";
    if (const auto near = closest_match(word, names)) std::cerr << "; did you mean '" << *near << "'?";
    std::cerr << "\ncommands:";
    for (const std::string& n : names) std::cerr << " " << n;
    std::cerr << "\nRun with --help for more information.\n";
    return 2;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    app.exit(e);
    std::vector<std::string> extras = app.remaining();
    for (CLI::App* sub : app.get_subcommands({})) {
      for (const std::string& x : sub->remaining()) extras.push_back(x);
    }
    const std::string hint = option_hint(app, extras);
    if (!hint.empty()) std::cerr << hint << "\n";
    return 2;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const InputError& e) {
    for (const InputError::Problem& p : e.problems()) std::cerr << "error: " << p.where << ": " << p.reason << "\n";
    return 2;
  } catch (const Interrupted&) {
    std::cerr << "interrupted: nothing written\n";
    return 130;
  } catch (const Infeasible& e) {
    std::cerr << "infeasible: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "internal error: out of memory (a work limit is missing: please report the input)\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 3;
  }
  return ctx.exit_code;
}

}  // namespace cafes::cli
