// The compare subcommand of sq-eval (compare_command.cpp).
#pragma once

namespace sq::cli {
// Exit code of `sq-eval compare` when the documents differ beyond tolerance: distinct from the
// codes every tool shares (1 is an internal error there, where diff(1) would use it).
constexpr int kExitDiffer = 6;
int RunCompare(int argc, char** argv);
}  // namespace sq::cli
