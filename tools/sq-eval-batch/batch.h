// The batch subcommand of sq-eval (batch.cpp).
#pragma once

namespace sq::cli {
int RunBatch(int argc, char** argv);
}
