// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The command registry: every subcommand is declared once, with its options, defaults and help;
// `--help` and docs/cli.md (`serpentine help-markdown`) are both generated from it.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "serpentine/core/geometry.h"
#include "serpentine/curve/grid.h"

namespace serpentine::cli {

/// What a subcommand does once its options are parsed. Throws InputError for bad input.
using Action = std::function<void()>;

/// A registered subcommand: it adds itself (options bound to its own state) to `app` and returns
/// the action to run when it is chosen.
struct CommandSpec {
  const char* name;
  const char* summary;
  std::function<Action(CLI::App& sub)> define;
};

/// The one list of subcommands, in the order --help shows them.
const std::vector<CommandSpec>& commands();

/// docs/cli.md, generated from the registered app.
std::string help_markdown(const CLI::App& app);

// Parsers for option values; errors name the option (`--grid`) and the expected form.
std::pair<int, int> parse_grid_size(const std::string& text, const std::string& option);
Cell parse_cell(const std::string& text, const std::string& option);
Box2 parse_box(const std::string& text, const std::string& option);
Vec3 parse_vec3(const std::string& text, const std::string& option);
/// Option validators: an output path must not be empty (it would write into the working
/// directory); a base name must be a plain file name (no directory part, not "." or "..").
CLI::Validator non_empty_path();
CLI::Validator plain_file_name();
/// A finite number in [lo, hi] (CLI::Range lets NaN through), for options of type double.
CLI::Validator number_in(double lo, double hi);

/// Comma-separated items, as given (label ids or names).
std::vector<std::string> split_list(const std::string& text);
/// `count` comma-separated numbers; `what` describes them in the error.
std::vector<double> parse_number_list(const std::string& text, const std::string& option, std::size_t count,
                                      const std::string& what);

}  // namespace serpentine::cli
