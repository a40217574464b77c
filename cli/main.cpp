// The `cafes` executable: wires the subcommands and maps errors to exit codes.
//   0 success, 1 the answer is negative (infeasible, violations),
//   2 bad input or usage, 3 internal error (a bug: please report it).
#include <iostream>

#include "cli/commands.hpp"
#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/version.hpp"

namespace {

/// `cafes --version`: the program's version and those of the libraries it was built with.
std::string version_text() {
  const cafes::BuildInfo& b = cafes::build_info();
  return std::string("cafes ") + b.cafes + "\nIpopt " + b.ipopt + "\nNLopt " + b.nlopt + "\nCGAL " + b.cgal +
         "\nEigen " + b.eigen + "\nBoost " + b.boost + "\nnlohmann/json " + b.nlohmann_json;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cafes: planner for cable-driven collaborative floating end-effectors"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text());
  cafes::cli::Context ctx;
  cafes::cli::setup_sag(app, ctx);
  cafes::cli::setup_scale(app, ctx);
  cafes::cli::setup_plan(app, ctx);
  cafes::cli::setup_verify(app, ctx);
  cafes::cli::setup_simulate(app, ctx);
  cafes::cli::setup_design(app, ctx);
  cafes::cli::setup_plan_house(app, ctx);
  cafes::cli::setup_twin(app, ctx);
  cafes::cli::setup_execute(app, ctx);
  cafes::install_interrupt_handlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const cafes::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const cafes::Interrupted& e) {
    std::cerr << "interrupted: nothing written\n";
    return 130;
  } catch (const cafes::Infeasible& e) {
    std::cerr << "infeasible: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 3;
  }
  return ctx.exit_code;
}
