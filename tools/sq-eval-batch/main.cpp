// sq-eval-batch: the batch subcommand of sq-eval (many scenes end to end in one program), in its own
// program because it loads the whole chain (PCL's filters, Ceres, Ipopt) that sq-eval's scene and
// score do not need; tools/sq-eval/main.cpp runs it for `sq-eval batch ...`. Call it as
// `sq-eval batch ...` or directly as `sq-eval-batch batch ...`.
#include <iostream>

#include "batch.h"
#include "cli.h"

int main(int argc, char** argv) {
  using namespace sq::cli;
  return RunTool("sq-eval", [&]() -> int {
    if (auto code = RunSubcommand(argc, argv, {{"batch", RunBatch}})) return *code;
    std::cerr << "sq-eval-batch: usage: sq-eval-batch batch [options] (see sq-eval batch --help)\n";
    return kExitUsage;
  });
}
