#!/bin/bash
# Every citation of the spec resolves in a fresh clone: each docs/*.md named in the code,
# the tests, CMake files or README exists; each `docs/model.md §N` has a "## §N" heading;
# each `docs/style.md "Section"` a heading of that name; each `docs/style.md habit N` (or
# §3.N) an item N in its "§3 Habits" list. Nothing points outside the repository
# (/work/shared, ../shared).
# usage: bash cli_docs.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
src=$(cd "$2/../.." && pwd)
. "$(dirname "$0")/../support/lib_check.sh"
cd "$src" || exit 1

where="src include tests cmake CMakeLists.txt README.md"
# the files cited
missing=""
for f in $(grep -rhoE --exclude=cli_docs.sh 'docs/[a-z_]+\.md' $where | sort -u); do
    [ -f "$f" ] || missing="$missing $f"
done
[ -z "$missing" ] && ok "every cited docs/*.md exists" || fail "cited but missing:$missing"

# docs/model.md §N (also "§1-§4", "§4, §6")
model_refs=$(grep -rhoE --exclude=cli_docs.sh 'docs/model\.md §[0-9]+((-|, )§[0-9]+)*' $where | grep -oE '§[0-9]+' | sort -u)
[ -n "$model_refs" ] && ok "found $(echo $model_refs | wc -w) distinct docs/model.md § numbers" ||
    fail "no docs/model.md § citation found (the grep is broken?)"
bad=""
for s in $model_refs; do
    grep -qE "^## $s " docs/model.md || bad="$bad $s"
done
[ -z "$bad" ] && ok "every cited docs/model.md § has its heading" || fail "docs/model.md lacks:$bad"
# "section N" spelled out
bad=""
for n in $(grep -rhoE --exclude=cli_docs.sh 'docs/model\.md section [0-9]+' $where | grep -oE '[0-9]+$' | sort -u); do
    grep -qE "^## §$n " docs/model.md || bad="$bad section $n"
done
[ -z "$bad" ] && ok "every 'docs/model.md section N' resolves" || fail "docs/model.md lacks:$bad"
# quoted section names, in either file
bad=""
while IFS= read -r ref; do
    [ -n "$ref" ] || continue
    file=${ref%% *}
    name=$(echo "$ref" | sed -E 's/^[^"]*"([^"]*)".*/\1/')
    grep -qE "^#+ $name\$" "$file" || bad="$bad [$ref]"
done < <(grep -rhoE --exclude=cli_docs.sh 'docs/(model|style|testing)\.md "[^"]+"' $where | sort -u)
[ -z "$bad" ] && ok "every quoted docs section exists" || fail "missing sections:$bad"
# habits: "docs/style.md habit N" and "docs/style.md §3.N"
habits=$(awk '/^## §3 Habits/{on=1; next} /^## /{on=0} on && /^[0-9]+\. /{sub(/\..*/, ""); print}' docs/style.md)
bad=""
for n in $(grep -rhoE --exclude=cli_docs.sh 'docs/style\.md (habit |§3\.)[0-9]+' $where | grep -oE '[0-9]+$' | sort -u); do
    echo "$habits" | grep -qx "$n" || bad="$bad $n"
done
[ -n "$habits" ] && [ -z "$bad" ] && ok "every cited docs/style.md habit exists" ||
    fail "docs/style.md habits missing:$bad (found: $(echo $habits))"

# the sections docs/model.md must have, in order (the model notes' numbering)
got=$(grep -oE '^## §[0-9]+' docs/model.md | tr -d '# ' | tr '\n' ' ')
[ "$got" = "§1 §2 §3 §4 §5 §6 §7 §8 " ] && ok "docs/model.md has §1..§8 in order" || fail "docs/model.md sections: $got"

# nothing outside the repository
out=$(grep -rlE '/work/shared|\.\./shared' $where docs .ci 2>/dev/null | grep -v 'tests/cli/cli_docs.sh')
[ -z "$out" ] && ok "no reference to /work/shared or ../shared" || fail "outside references in: $out"
finish cli_docs
