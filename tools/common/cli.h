// The option layer every tool shares: each option is declared once (name, short letter, help,
// bound variable, range), and that one declaration drives getopt_long, validation and the --help
// text (whose defaults are the bound variables' values at declaration time). The common flags mean
// the same in every tool: -h/--help, --version, -v/--verbose, -q/--quiet, and, where a tool has
// them, -o/--output and --seed.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sq/core/geometry.h"
#include "sq/core/status.h"

namespace sq::cli {

// Exit codes of docs/design.md, the same in every tool.
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,  // a bug (an unexpected exception); please report it
  kExitUsage = 2,     // bad command line
  kExitInput = 3,     // unreadable or invalid input
  kExitSolver = 4,    // the solver could not produce a valid result / no feasible grasp
  kExitOutput = 5,    // an output could not be written (full disk, closed pipe)
};
int ExitCodeFor(const Status& status);
const char* ExitCodeHelp();  // the table above, for --help

struct ToolInfo {
  std::string name;      // "sq-fit"
  std::string synopsis;  // "[options] [INPUT|-]"
  std::string summary;   // one paragraph: what the tool does
  std::string examples;  // lines of example pipelines
};

// Verbosity shared by the tools: 0 = -q (errors only), 1 = default, 2 = -v.
int Verbosity();
// Diagnostics on stderr, prefixed with the tool name. Info is hidden by -q, Detail shown only by -v.
void Info(const std::string& message);
void Detail(const std::string& message);
void Warn(const std::string& message);
// Prints "tool: message" for a failure and returns its exit code.
int Fail(const Status& status);

class OptionTable {
 public:
  explicit OptionTable(ToolInfo info);

  void Flag(const char* name, char short_name, const char* help, bool* target);
  void String(const char* name, char short_name, const char* metavar, const char* help, std::string* target);
  void Double(const char* name, char short_name, const char* metavar, const char* help, double* target,
              double min = -std::numeric_limits<double>::infinity(),
              double max = std::numeric_limits<double>::infinity());
  void Int(const char* name, char short_name, const char* metavar, const char* help, int* target,
           int min = std::numeric_limits<int>::min(), int max = std::numeric_limits<int>::max());
  void Size(const char* name, char short_name, const char* metavar, const char* help, std::size_t* target,
            std::size_t min = 0, std::size_t max = std::numeric_limits<std::size_t>::max());
  // One of `choices`; anything else is a usage error that lists them.
  void Choice(const char* name, char short_name, const char* help, std::vector<std::string> choices,
              std::string* target);
  // `count` comma-separated numbers ("a,b,c,d"); count 0 accepts any number of them.
  void Doubles(const char* name, char short_name, const char* metavar, const char* help, int count,
               std::vector<double>* target);
  // The standard -o/--output (default "-", stdout) and --seed.
  void Output(std::string* target, const char* help = "output file, '-' for stdout");
  void Seed(std::uint64_t* target);

  // Parses argv. On success returns the positional arguments; on --help / --version prints to
  // stdout and sets exit_now with code 0; on a usage error prints the problem and a hint to stderr
  // and sets exit_now with code 2.
  struct Outcome {
    bool exit_now = false;
    int exit_code = kExitOk;
    std::vector<std::string> positional;
  };
  Outcome Parse(int argc, char** argv, std::size_t max_positional = 1);

  std::string Help() const;

 private:
  struct Option {
    std::string name;
    char short_name = 0;
    std::string metavar;  // empty: a flag without argument
    std::string help;
    std::string default_text;
    std::function<Status(const char*)> set;
  };
  void Add(Option option);

  ToolInfo info_;
  std::vector<Option> options_;
};

// An option value that is either a point, three finite comma-separated numbers read as
// OptionTable::Doubles reads them ("0.1,-0.2,0.35"), or exactly one of a tool's keywords
// (sq-fit --viewpoint auto|pcd|none|X,Y,Z).
struct PointOrKeyword {
  std::string keyword;           // the keyword given; empty when a point was given
  std::array<double, 3> point{};  // the point, when `keyword` is empty
};
// Parses `text`, the value of --`option`. Anything else is InvalidArgument (exit 2):
// "--viewpoint: expected X,Y,Z (three finite numbers), auto, pcd or none, got '1,2'".
Expected<PointOrKeyword> ParsePointOrKeyword(const std::string& option, const std::string& text,
                                             const std::vector<std::string>& keywords);

// The point an X,Y,Z option (OptionTable::Doubles with count 3) was given, nullopt when the option
// was absent (`xyz` empty).
std::optional<Vector3d> PointIfGiven(const std::vector<double>& xyz);

// A tool with subcommands (sq-eval scene|score|...): each subcommand's name and body. When argv[1]
// names one, runs it with the arguments from its name on (argc - 1, argv + 1) and returns its exit
// code; nothing (nullopt, nothing run) when argc < 2 or no subcommand has that name.
using SubcommandBody = int (*)(int argc, char** argv);
std::optional<int> RunSubcommand(int argc, char** argv,
                                 const std::vector<std::pair<const char*, SubcommandBody>>& subcommands);

// The program `name` in this executable's own directory (sq-eval's siblings are installed and
// built beside it); `name` itself when /proc/self/exe cannot be read.
std::string SiblingPath(const std::string& name);

// Runs the sibling program args[0] (SiblingPath) with the arguments args[1..] as a child process
// and waits for it: its exit code, -1 when a signal ended it (127 when it could not be started).
Expected<int> RunSibling(const std::vector<std::string>& args);

// Replaces this process with the program `name` from this executable's own directory (sq-eval's
// siblings: sq-eval-report, sq-eval-batch), passing argv unchanged. Returns only when that fails,
// with the internal-error exit code and a message naming the program (and `built_when`, the
// condition under which it is built, if any).
int ExecSibling(const char* name, char** argv, const std::string& built_when = "");

// Runs a tool's body: ignores SIGPIPE (so a closed pipe is a write error, not a silent death),
// sets the program name for messages, and turns an escaped exception into exit 1 with a message.
int RunTool(const char* name, const std::function<int()>& body);

}  // namespace sq::cli
