#include <exception>
#include <iostream>

#include "core/base/error.hpp"
#include "tools/commands/command.hpp"

namespace navcal::tools {

int RunCommandLine(CLI::App& app, const CommandRun& run, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "navcal: " << e.what() << "\n";
    return 2;
  }
  try {
    return run ? run() : 2;
  } catch (const core::InputError& e) {
    std::cerr << "navcal: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "navcal: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace navcal::tools
