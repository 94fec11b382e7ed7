#include "cli.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <getopt.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

#ifndef SQ_VERSION
#define SQ_VERSION "unknown"
#endif

namespace sq::cli {
namespace {

std::string g_program = "sq";
int g_verbosity = 1;

std::string FormatDouble(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// The number syntax of every numeric option: the whole text, blanks around it aside, is one
// decimal strtod number (not hexadecimal), finite and neither overflowing nor underflowing. False
// (and *out untouched) for anything else. Blanks are allowed on both sides so that "1, 2, 3" and
// "1 ,2 ,3" read alike (strtod alone skips leading blanks only).
bool ParseFiniteNumber(const char* text, double* out) {
  std::string number(text);
  const std::size_t first = number.find_first_not_of(" \t");
  if (first == std::string::npos) return false;
  number = number.substr(first, number.find_last_not_of(" \t") - first + 1);
  if (number.find_first_of("xX \t") != std::string::npos) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(number.c_str(), &end);
  if (end == number.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// The items of a comma-separated value, empty ones kept ("1,,3" has three, "" has one).
std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    items.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return items;
}

Status ParseDouble(const char* text, const std::string& option, double min, double max, double* out) {
  double v;
  if (!ParseFiniteNumber(text, &v)) return InvalidArgument("--" + option + ": '" + text + "' is not a number");
  if (v < min || v > max)
    return InvalidArgument("--" + option + ": " + text + " is out of range [" + FormatDouble(min) + ", " +
                           FormatDouble(max) + "]");
  *out = v;
  return Status::Ok();
}

Status ParseInteger(const char* text, const std::string& option, long long min, long long max, long long* out) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE)
    return InvalidArgument("--" + option + ": '" + text + "' is not a whole number");
  if (v < min || v > max)
    return InvalidArgument("--" + option + ": " + text + " is out of range [" + std::to_string(min) + ", " +
                           std::to_string(max) + "]");
  *out = v;
  return Status::Ok();
}

}  // namespace

int ExitCodeFor(const Status& status) {
  switch (status.code()) {
    case StatusCode::kOk: return kExitOk;
    case StatusCode::kInvalidArgument: return kExitUsage;
    case StatusCode::kInvalidInput: return kExitInput;
    case StatusCode::kSolverFailure:
    case StatusCode::kInfeasible: return kExitSolver;
    case StatusCode::kIoError: return kExitOutput;
    case StatusCode::kInternal: return kExitInternal;
  }
  return kExitInternal;
}

const char* ExitCodeHelp() {
  return "Exit codes: 0 success, 1 internal error, 2 bad usage, 3 unreadable or invalid input,\n"
         "            4 no valid solution (solver failure / infeasible), 5 output not written.\n";
}

int Verbosity() { return g_verbosity; }
void Info(const std::string& m) {
  if (g_verbosity >= 1) std::cerr << g_program << ": " << m << "\n";
}
void Detail(const std::string& m) {
  if (g_verbosity >= 2) std::cerr << g_program << ": " << m << "\n";
}
void Warn(const std::string& m) { std::cerr << g_program << ": warning: " << m << "\n"; }
int Fail(const Status& status) {
  std::cerr << g_program << ": error: " << status.message() << "\n";
  return ExitCodeFor(status);
}

OptionTable::OptionTable(ToolInfo info) : info_(std::move(info)) { g_program = info_.name; }

void OptionTable::Add(Option option) { options_.push_back(std::move(option)); }

void OptionTable::Flag(const char* name, char s, const char* help, bool* target) {
  Add({name, s, "", help, *target ? "on" : "off", [target](const char*) {
         *target = true;
         return Status::Ok();
       }});
}

void OptionTable::String(const char* name, char s, const char* metavar, const char* help, std::string* target) {
  Add({name, s, metavar, help, target->empty() ? "none" : *target, [target](const char* v) {
         *target = v;
         return Status::Ok();
       }});
}

void OptionTable::Double(const char* name, char s, const char* metavar, const char* help, double* target, double min,
                         double max) {
  std::string n = name;
  Add({name, s, metavar, help, FormatDouble(*target),
       [=](const char* v) { return ParseDouble(v, n, min, max, target); }});
}

void OptionTable::Int(const char* name, char s, const char* metavar, const char* help, int* target, int min, int max) {
  std::string n = name;
  Add({name, s, metavar, help, std::to_string(*target), [=](const char* v) {
         long long x;
         SQ_RETURN_IF_ERROR(ParseInteger(v, n, min, max, &x));
         *target = static_cast<int>(x);
         return Status::Ok();
       }});
}

void OptionTable::Size(const char* name, char s, const char* metavar, const char* help, std::size_t* target,
                       std::size_t min, std::size_t max) {
  std::string n = name;
  const long long lmax = max > std::size_t(std::numeric_limits<long long>::max())
                             ? std::numeric_limits<long long>::max()
                             : static_cast<long long>(max);
  Add({name, s, metavar, help, std::to_string(*target), [=](const char* v) {
         long long x;
         SQ_RETURN_IF_ERROR(ParseInteger(v, n, static_cast<long long>(min), lmax, &x));
         *target = static_cast<std::size_t>(x);
         return Status::Ok();
       }});
}

void OptionTable::Choice(const char* name, char s, const char* help, std::vector<std::string> choices,
                         std::string* target) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
  std::string n = name;
  Add({name, s, list, help, *target, [=](const char* v) {
         for (const auto& c : choices)
           if (c == v) {
             *target = v;
             return Status::Ok();
           }
         return InvalidArgument("--" + n + ": '" + v + "' is not one of " + list);
       }});
}

void OptionTable::Doubles(const char* name, char s, const char* metavar, const char* help, int count,
                          std::vector<double>* target) {
  std::string def;
  for (double d : *target) def += (def.empty() ? "" : ",") + FormatDouble(d);
  std::string n = name;
  Add({name, s, metavar, help, def.empty() ? "none" : def, [=](const char* v) {
         std::vector<double> values;
         for (const std::string& item : SplitCommas(v)) {
           double x;
           SQ_RETURN_IF_ERROR(ParseDouble(item.c_str(), n, -std::numeric_limits<double>::infinity(),
                                          std::numeric_limits<double>::infinity(), &x));
           values.push_back(x);
         }
         if (count > 0 && static_cast<int>(values.size()) != count)
           return InvalidArgument("--" + n + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                                  std::to_string(values.size()));
         *target = values;
         return Status::Ok();
       }});
}

void OptionTable::Output(std::string* target, const char* help) { String("output", 'o', "FILE", help, target); }

void OptionTable::Seed(std::uint64_t* target) {
  Add({"seed", 0, "N", "random seed (results are deterministic for a given seed)", std::to_string(*target),
       [target](const char* v) {
         long long x;
         SQ_RETURN_IF_ERROR(ParseInteger(v, "seed", 0, std::numeric_limits<long long>::max(), &x));
         *target = static_cast<std::uint64_t>(x);
         return Status::Ok();
       }});
}

std::string OptionTable::Help() const {
  std::ostringstream s;
  s << "Usage: " << info_.name << " " << info_.synopsis << "\n\n" << info_.summary << "\n\nOptions:\n";
  auto line = [&s](const std::string& left, const std::string& help, const std::string& def) {
    s << "  " << left;
    if (left.size() < 30)
      s << std::string(30 - left.size(), ' ');
    else
      s << "\n" << std::string(32, ' ');
    s << help;
    if (!def.empty()) s << " [default: " << def << "]";
    s << "\n";
  };
  for (const auto& o : options_) {
    std::string left = o.short_name ? std::string("-") + o.short_name + ", " : "    ";
    left += "--" + o.name;
    if (!o.metavar.empty()) left += " " + o.metavar;
    line(left, o.help, o.metavar.empty() ? "" : o.default_text);
  }
  line("-v, --verbose", "report each step's time and point counts on stderr", "");
  line("-q, --quiet", "print only errors", "");
  line("-h, --help", "show this help and exit", "");
  line("    --version", "show the version and exit", "");
  s << "\n" << ExitCodeHelp();
  if (!info_.examples.empty()) s << "\nExamples:\n" << info_.examples << "\n";
  return s.str();
}

OptionTable::Outcome OptionTable::Parse(int argc, char** argv, std::size_t max_positional) {
  Outcome outcome;
  std::vector<struct option> longopts;
  std::string shorts = ":";  // leading ':' makes getopt report a missing argument as ':'
  const int kBase = 1000;
  for (std::size_t i = 0; i < options_.size(); ++i) {
    const auto& o = options_[i];
    longopts.push_back({o.name.c_str(), o.metavar.empty() ? no_argument : required_argument, nullptr,
                        o.short_name ? o.short_name : static_cast<int>(kBase + i)});
    if (o.short_name) {
      shorts += o.short_name;
      if (!o.metavar.empty()) shorts += ':';
    }
  }
  enum { kVersion = 900 };
  longopts.push_back({"help", no_argument, nullptr, 'h'});
  longopts.push_back({"version", no_argument, nullptr, kVersion});
  longopts.push_back({"verbose", no_argument, nullptr, 'v'});
  longopts.push_back({"quiet", no_argument, nullptr, 'q'});
  longopts.push_back({nullptr, 0, nullptr, 0});
  shorts += "hvq";

  auto usage_error = [&](const std::string& message) {
    std::cerr << info_.name << ": " << message << "\nTry '" << info_.name << " --help' for more information.\n";
    outcome.exit_now = true;
    outcome.exit_code = kExitUsage;
    return outcome;
  };

  optind = 1;
  opterr = 0;
  int c;
  while ((c = getopt_long(argc, argv, shorts.c_str(), longopts.data(), nullptr)) != -1) {
    if (c == 'h') {
      std::cout << Help();
      outcome.exit_now = true;
      return outcome;
    }
    if (c == kVersion) {
      std::cout << info_.name << " " << SQ_VERSION << "\n";
      outcome.exit_now = true;
      return outcome;
    }
    if (c == 'v') {
      g_verbosity = 2;
      continue;
    }
    if (c == 'q') {
      g_verbosity = 0;
      continue;
    }
    if (c == '?') {
      const std::string bad = optopt ? std::string("-") + static_cast<char>(optopt) : std::string(argv[optind - 1]);
      return usage_error("unknown option '" + bad + "'");
    }
    if (c == ':') {
      const std::string bad = optopt && optopt < 256 ? std::string("-") + static_cast<char>(optopt)
                                                     : std::string(argv[optind - 1]);
      return usage_error("option '" + bad + "' needs a value");
    }
    const Option* opt = nullptr;
    if (c >= kBase) {
      opt = &options_[c - kBase];
    } else {
      for (const auto& o : options_)
        if (o.short_name == c) opt = &o;
    }
    if (!opt) return usage_error("unhandled option");
    Status st = opt->set(optarg);
    if (!st.ok()) return usage_error(st.message());
  }
  for (int i = optind; i < argc; ++i) outcome.positional.push_back(argv[i]);
  if (outcome.positional.size() > max_positional)
    return usage_error("too many arguments (unexpected '" + outcome.positional[max_positional] + "')");
  return outcome;
}

Expected<PointOrKeyword> ParsePointOrKeyword(const std::string& option, const std::string& text,
                                             const std::vector<std::string>& keywords) {
  PointOrKeyword result;
  for (const auto& k : keywords)
    if (text == k) {
      result.keyword = k;
      return result;
    }
  const std::vector<std::string> items = SplitCommas(text);
  bool point = items.size() == 3;
  for (std::size_t k = 0; point && k < 3; ++k) point = ParseFiniteNumber(items[k].c_str(), &result.point[k]);
  if (point) return result;
  std::string expected = "X,Y,Z (three finite numbers)";
  for (std::size_t k = 0; k < keywords.size(); ++k) expected += (k + 1 < keywords.size() ? ", " : " or ") + keywords[k];
  return InvalidArgument("--" + option + ": expected " + expected + ", got '" + text.substr(0, 60) + "'");
}

std::optional<Vector3d> PointIfGiven(const std::vector<double>& xyz) {
  if (xyz.empty()) return std::nullopt;
  return Vector3d(xyz[0], xyz[1], xyz[2]);
}

std::optional<int> RunSubcommand(int argc, char** argv,
                                 const std::vector<std::pair<const char*, SubcommandBody>>& subcommands) {
  if (argc < 2) return std::nullopt;
  for (const auto& [name, body] : subcommands)
    if (std::strcmp(argv[1], name) == 0) return body(argc - 1, argv + 1);
  return std::nullopt;
}

std::string SiblingPath(const std::string& name) {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return name;
  const std::string exe(self, std::size_t(n));
  return exe.substr(0, exe.find_last_of('/') + 1) + name;
}

int ExecSibling(const char* name, char** argv, const std::string& built_when) {
  const std::string path = SiblingPath(name);
  std::cout.flush();
  execv(path.c_str(), argv);
  return Fail(Internal(path + ": cannot run (" + std::strerror(errno) + "); it is built with " + g_program + built_when));
}

Expected<int> RunSibling(const std::vector<std::string>& args) {
  if (args.empty()) return InvalidArgument("RunSibling: no program given");
  const std::string path = SiblingPath(args[0]);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv[0] = const_cast<char*>(path.c_str());
  argv.push_back(nullptr);
  std::cout.flush();
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) return Internal(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    execv(path.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int RunTool(const char* name, const std::function<int()>& body) {
  g_program = name;
  // A closed pipe (EPIPE) and a file-size limit (EFBIG, `ulimit -f`, like a full disk) become write
  // errors that the tool reports and cleans up after, instead of signals that kill it mid-write and
  // leave its temporary file behind.
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);
  // A closed standard descriptor (`sq-fit in.pcd >&-`) would be reused by the next open(), and
  // "stdout" would then land in an input or temporary file. Hold each closed one with a read-only
  // /dev/null: reads see an empty input, writes fail with EBADF and are reported (exit 5).
  for (int fd = 0; fd <= 2; ++fd)
    if (::fcntl(fd, F_GETFD) == -1 && errno == EBADF) {
      const int held = ::open("/dev/null", O_RDONLY);
      if (held >= 0 && held != fd) {
        ::dup2(held, fd);
        ::close(held);
      }
    }
  try {
    return body();
  } catch (const std::bad_alloc&) {
    std::cerr << name << ": error: out of memory\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << name << ": internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace sq::cli
