// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine: parses the command line, runs one command, and turns every error into one line.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "command.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/memory.h"
#include "serpentine/core/progress.h"
#include "serpentine/exporters/curve_files.h"
#include "serpentine/render/library_version.h"
#include "serpentine/skeleton/library_version.h"
#include "serpentine/volume/library_version.h"

namespace {

constexpr int kBadInput = 2;
constexpr int kInternal = 1;

int fail(const std::string& line, int code) {
  std::fprintf(stderr, "serpentine: error: %s\n", line.c_str());
  return code;
}

void print_version() {
  std::cout << "serpentine " << SERPENTINE_VERSION << "\n"
            << "  " << serpentine::volume_library_version() << "\n"
            << "  " << serpentine::skeleton_library_version() << "\n"
            << "  " << serpentine::render_library_version() << "\n"
            << "  " << serpentine::io_library_version() << "\n"
            << "Licence GPL-3.0-or-later.\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace serpentine;
  CLI::App app{
      "Serpentine builds focus+context illustrations along snaking paths: a tubular structure laid "
      "along a generated 3D snaking curve that travels toward the viewer.",
      "serpentine"};
  app.fallthrough();
  app.require_subcommand(0, 1);
  int verbosity = 0;
  bool quiet = false, version = false;
  app.add_flag("-v,--verbose", verbosity, "more log output (repeat for more)");
  app.add_flag("-q,--quiet", quiet, "warnings and errors only, no progress display");
  app.add_flag("--version", version, "print the version and the libraries built in");

  cli::Action action;
  for (const cli::CommandSpec& spec : cli::commands()) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.summary);
    sub->group("Commands");
    cli::Action run = spec.define(*sub);
    sub->callback([&action, run] { action = run; });
  }
  bool markdown = false;
  app.add_subcommand("help-markdown", "print docs/cli.md")->group("")->callback([&] { markdown = true; });

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(std::string("command line: ") + e.what(), kBadInput);
  }
  set_log_verbosity(quiet ? -1 : verbosity);
  Progress::set_quiet(quiet);
  if (version) return print_version(), 0;
  if (markdown) return std::cout << cli::help_markdown(app), 0;
  if (!action) {
    std::cerr << app.help();
    return fail("command line: a command expected (see above)", kBadInput);
  }
  exit_on_interrupt();
  try {
    action();
  } catch (const std::bad_alloc&) {
    // Big allocations are checked against memory_available() first (require_memory); this is the
    // rest: the input asked for more than the machine has.
    const std::string task = last_task();
    return fail("not enough memory" + (task.empty() ? std::string() : " for " + task) + " (" +
                    format_bytes(double(memory_available())) + " available)",
                kBadInput);
  } catch (const InputError& e) {
    return fail(e.what(), kBadInput);
  } catch (const IoError& e) {
    return fail(e.what(), kInternal);
  } catch (const std::exception& e) {
    return fail(std::string("internal: ") + e.what(), kInternal);
  }
  return 0;
}
