#!/usr/bin/env bash
# Mutation check of the snapshot tests (book, "Snapshot tests").
#
# For every line `file | text | replacement` of a mutation list (default
# scripts/mutations.txt): replace the first occurrence of `text` in `file`
# (one line), run `cargo test --test suite snapshots::`, record which snapshots
# failed, and restore the file with `git checkout -- file`. Prints a
# Markdown table: mutation, file:line, failed snapshots ("NOT CAUGHT" if the
# test passed, "build error" if the mutant does not compile).
#
# Usage: scripts/mutation-check.sh [LIST] > table.md     (from the repository root)
# Needs a clean working tree for the mutated files.
set -u
list=${1:-scripts/mutations.txt}
cd "$(git rev-parse --show-toplevel)" || exit 2
current=""
restore() { [ -n "$current" ] && git checkout -- "$current"; current=""; }
trap 'restore; exit 130' INT TERM
trim() { local s=$1; s=${s#"${s%%[![:space:]]*}"}; s=${s%"${s##*[![:space:]]}"}; printf '%s' "$s"; }

echo "| # | mutation | file:line | failed snapshots |"
echo "|---:|---|---|---|"
total=$(ls scenarios/*.ron | wc -l)
n=0
while IFS= read -r entry || [ -n "$entry" ]; do
  case "$entry" in ''|'#'*) continue ;; esac
  file=$(trim "${entry%% | *}")
  rest=${entry#* | }
  old=$(trim "${rest%% | *}")
  new=$(trim "${rest#* | }")
  n=$((n + 1))
  shown_old=${old//|/\\|}
  shown_new=${new//|/\\|}
  if ! git diff --quiet -- "$file"; then
    echo "| $n | \`$shown_old\` → \`$shown_new\` | $file | skipped: file has local changes |"
    continue
  fi
  line=$(grep -nF -m1 -- "$old" "$file" | cut -d: -f1)
  if [ -z "$line" ]; then
    echo "| $n | \`$shown_old\` → \`$shown_new\` | $file | stale: text not found |"
    continue
  fi
  current=$file
  OLD=$old NEW=$new LINE=$line perl -i -pe 's/\Q$ENV{OLD}\E/$ENV{NEW}/ if $. == $ENV{LINE}' "$file"
  log=$(INSTA_UPDATE=no cargo test --quiet --test suite snapshots:: 2>&1)
  status=$?
  restore
  if [ $status -eq 0 ]; then
    result="**NOT CAUGHT**"
  elif failed=$(printf '%s\n' "$log" | grep -m1 '^FAILED SNAPSHOTS:'); then
    names=${failed#FAILED SNAPSHOTS:}
    count=$(printf '%s' "$names" | wc -w)
    if [ "$count" -eq "$total" ]; then
      result="all $total"
    else
      result="$count:$names"
    fi
  elif printf '%s\n' "$log" | grep -q '^error\(\[E[0-9]*\]\)\?:'; then
    result="build error"
  else
    result="failed (no snapshot list; see cargo output)"
  fi
  echo "| $n | \`$shown_old\` → \`$shown_new\` | $file:$line | $result |"
done < "$list"
