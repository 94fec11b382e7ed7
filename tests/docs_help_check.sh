#!/usr/bin/env bash
# Checks that the tool pages in docs/ and the tools' --help list the same long options.
#
#   tests/docs_help_check.sh DOCS_DIR TOOL_OR_DIR...
#
# Each TOOL is a built tool binary (its page is DOCS_DIR/<basename>.md); a DIR stands for every
# tool of the toolkit found in it (DIR/<tool> or DIR/<tool>/<tool>). For each tool, and for each
# subcommand of a tool with subcommands (sq-eval: the "Subcommands:" list of its --help;
# sq-eval-report: the "aggregate|render" of its usage line), every long option that --help lists
# (option lines: "  -x, --name ..." or "      --name ...") must appear in the first column of an
# options table of the page ("| `--name ARG` | ..."), and every --option in the first column of
# such a table must be one that --help lists. A subcommand's options are looked for in its own
# section of the page: from the level-2 heading ending in the subcommand's name ("## sq-eval
# scene", backticks allowed) to the next level-1 or level-2 heading. Exit 0 when everything
# matches, 1 with one line per mismatch otherwise, 2 on bad usage.
set -euo pipefail

readonly KNOWN_TOOLS=(stereo-cloud sq-filter sq-fit sq-grasp sq-eval sq-eval-report)

usage() {
  echo "usage: $0 DOCS_DIR TOOL_OR_DIR..." >&2
  exit 2
}

[[ $# -ge 2 ]] || usage
docs_dir=$1
shift
[[ -d $docs_dir ]] || { echo "docs_help_check: $docs_dir: not a directory" >&2; exit 2; }

tools=()
for arg in "$@"; do
  if [[ -d $arg ]]; then
    for name in "${KNOWN_TOOLS[@]}"; do
      if [[ -x $arg/$name && ! -d $arg/$name ]]; then
        tools+=("$arg/$name")
      elif [[ -x $arg/$name/$name ]]; then
        tools+=("$arg/$name/$name")
      fi
    done
  elif [[ -x $arg ]]; then
    tools+=("$arg")
  else
    echo "docs_help_check: $arg: not an executable or a directory" >&2
    exit 2
  fi
done
[[ ${#tools[@]} -gt 0 ]] || { echo "docs_help_check: no tools found in: $*" >&2; exit 2; }

failures=0
checks=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# The long options of a --help text (stdin), one per line, without the dashes.
help_options() {
  sed -n -E 's/^  (-[[:alnum:]], |    )--([[:alnum:]][[:alnum:]-]*).*/\2/p' | sort -u
}

# The section of a page for a subcommand (stdin: the page), or the whole page when SUB is empty.
page_section() {
  local sub=$1
  if [[ -z $sub ]]; then
    cat
    return
  fi
  awk -v sub_name="$sub" '
    /^##?[[:space:]]/ {
      heading = $0
      gsub(/`/, "", heading)
      sub(/[[:space:]]+$/, "", heading)
      level2 = heading ~ /^##[[:space:]]/
      n = split(heading, words, /[[:space:]]+/)
      inside = level2 && n >= 2 && words[n] == sub_name
      if (inside) found = 1
    }
    inside { print }
    END { if (!found) exit 3 }'
}

# The long options named in the first column of the options tables of a page text (stdin).
table_options() {
  awk -F'|' '/^[[:space:]]*\|/ && $2 ~ /`[^`]*--[[:alnum:]]/ { print $2 }' |
    grep -o -E -- '(^|[^[:alnum:]-])--[[:alnum:]][[:alnum:]-]*' |
    sed -E 's/^[^-]*--//' | sort -u || true
}

# Compares one --help text with one page (or its section for a subcommand).
check_one() {
  local label=$1 page=$2 sub=$3 help_text=$4
  local section documented listed
  checks=$((checks + 1))
  if ! section=$(page_section "$sub" <"$page"); then
    fail "$label: $page has no section '## ... $sub' for the subcommand"
    return
  fi
  listed=$(help_options <<<"$help_text")
  documented=$(table_options <<<"$section")
  if [[ -z $listed ]]; then
    fail "$label: --help lists no long option (is its output what this check expects?)"
    return
  fi
  local where="$page"
  [[ -z $sub ]] || where="$page, section '$sub'"
  local option
  while IFS= read -r option; do
    [[ -n $option ]] || continue
    grep -qx -- "$option" <<<"$documented" ||
      fail "$label: --$option is in --help but not in an options table of $where"
  done <<<"$listed"
  while IFS= read -r option; do
    [[ -n $option ]] || continue
    grep -qx -- "$option" <<<"$listed" ||
      fail "$label: --$option is in an options table of $where but not in --help"
  done <<<"$documented"
}

# Runs a tool's help; the text on stdout. A non-zero exit or an empty text is a failure.
help_of() {
  local out
  if ! out=$("$@" 2>&1); then
    return 1
  fi
  [[ -n $out ]] || return 1
  printf '%s\n' "$out"
}

for tool in "${tools[@]}"; do
  name=$(basename "$tool")
  # sq-eval-sim's and sq-eval-batch's one subcommand each is documented, and checked, as `sq-eval
  # simulate` and `sq-eval batch` in sq-eval.md (sq-eval runs them for those subcommands).
  [[ $name == sq-eval-sim || $name == sq-eval-batch ]] && continue
  page=$docs_dir/$name.md
  if [[ ! -f $page ]]; then
    fail "$name: no page $page"
    continue
  fi
  case $name in
    sq-eval)
      if ! top=$(help_of "$tool" --help); then
        fail "$name: '$tool --help' failed"
        continue
      fi
      subs=$(sed -n '/^Subcommands:/,/^[^ ]/ s/^  \([a-z][a-z-]*\) .*/\1/p' <<<"$top")
      [[ -n $subs ]] || fail "$name: --help lists no subcommands"
      ;;
    sq-eval-report)
      # Without arguments it prints "usage: sq-eval-report aggregate|render [options] ..." (exit 2).
      usage_line=$("$tool" 2>&1 || true)
      subs=$(grep -o -E "$name [a-z|-]+" <<<"$usage_line" | head -n 1 | cut -d' ' -f2 | tr '|' '\n' || true)
      [[ -n $subs ]] || fail "$name: its usage line names no subcommands: $usage_line"
      ;;
    *)
      subs=""
      ;;
  esac
  if [[ -z $subs ]]; then
    [[ $name == sq-eval || $name == sq-eval-report ]] && continue
    if ! text=$(help_of "$tool" --help); then
      fail "$name: '$tool --help' failed"
      continue
    fi
    check_one "$name" "$page" "" "$text"
    continue
  fi
  while IFS= read -r sub; do
    # simulate runs sq-eval-sim, which is not built without MuJoCo.
    if [[ $name == sq-eval && $sub == simulate && ! -x $(dirname "$tool")/sq-eval-sim ]]; then
      echo "docs_help_check: sq-eval-sim not built (no MuJoCo): 'sq-eval simulate' not checked"
      continue
    fi
    if ! text=$(help_of "$tool" "$sub" --help); then
      fail "$name $sub: '$tool $sub --help' failed"
      continue
    fi
    check_one "$name $sub" "$page" "$sub" "$text"
  done <<<"$subs"
done

if [[ $failures -gt 0 ]]; then
  echo "docs_help_check: $failures mismatch(es) between docs and --help ($checks help texts checked)"
  exit 1
fi
echo "docs_help_check: ok, $checks help texts match their pages in $docs_dir"
