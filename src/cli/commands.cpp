// SPDX-License-Identifier: GPL-3.0-or-later
// The one list of subcommands.
#include "command.h"

namespace serpentine::cli {

CommandSpec path_command();
CommandSpec curve_command();
CommandSpec tube_command();
CommandSpec render_command();
CommandSpec run_command();
CommandSpec demo_command();
CommandSpec volume_command();
CommandSpec sample_command();
CommandSpec sculpt_command();
CommandSpec skeleton_command();
CommandSpec deform_command();

const std::vector<CommandSpec>& commands() {
  static const std::vector<CommandSpec> list{path_command(),     curve_command(),  tube_command(),
                                             volume_command(),   sample_command(), sculpt_command(),
                                             skeleton_command(), deform_command(), render_command(),
                                             run_command(),      demo_command()};
  return list;
}

}  // namespace serpentine::cli
