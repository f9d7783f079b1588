// SPDX-License-Identifier: GPL-3.0-or-later
// The one list of subcommands.
#include "command.h"

namespace serpentine::cli {

CommandSpec path_command();
CommandSpec curve_command();

const std::vector<CommandSpec>& commands() {
  static const std::vector<CommandSpec> list{path_command(), curve_command()};
  return list;
}

}  // namespace serpentine::cli
