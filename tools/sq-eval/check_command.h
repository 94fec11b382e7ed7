// The check subcommand of sq-eval (check_command.cpp).
#pragma once

namespace sq::cli {
int RunCheck(int argc, char** argv);
}  // namespace sq::cli
