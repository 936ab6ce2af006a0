#!/usr/bin/env bash
# test_doc_tables.sh: the option tables in the documents are the code's rows (issue 17).
#
# api/FORMATS.md (the job settings, the solver options) and server/README.md (the daemon
# settings) hold Markdown tables between "<!-- BEGIN generated: NAME ... -->" markers that
# landopt-doc-tables (tools/doc_tables.c) writes from the rows the parser reads. This test
#   1. checks both documents (landopt-doc-tables --check): a row, default, range, unit or
#      sentence changed in the code without `cmake --build build --target doc-tables` fails;
#   2. checks that the check can fail: a copy of FORMATS.md with one default edited by hand
#      (grid.nodes 60 -> 61) must be refused, naming the block and the command that fixes it;
#   3. checks a few cells against the daemon itself: the defaults `landoptd --help` prints for
#      workers, max_nodes and max_wall_s are those of the daemon table.
set -euo pipefail
bin="$LANDOPT_BUILD_DIR/tools/landopt-doc-tables"
src="$LANDOPT_SOURCE_DIR"
tmp="$LANDOPT_TEST_TMP"
mkdir -p "$tmp"
fail=0

echo "1. the documents' generated tables equal the rows"
if "$bin" --check "$src/api/FORMATS.md" "$src/server/README.md"; then
  echo "   ok: api/FORMATS.md and server/README.md"
else
  echo "   FAIL: a generated table differs (see above)"; fail=1
fi

echo "2. a hand-edited default is refused"
sed 's/^| grid.nodes | 60 |/| grid.nodes | 61 |/' "$src/api/FORMATS.md" > "$tmp/FORMATS.md"
if cmp -s "$src/api/FORMATS.md" "$tmp/FORMATS.md"; then
  echo "   FAIL: the edit did not apply (no '| grid.nodes | 60 |' row)"; fail=1
elif out=$("$bin" --check "$tmp/FORMATS.md" 2>&1); then
  echo "   FAIL: --check accepted grid.nodes 61 (the row says 60)"; fail=1
else
  echo "   got: $out"
  case "$out" in
    *"'job' differs"*"doc-tables"*) echo "   ok: refused, naming the block and the fix" ;;
    *) echo "   FAIL: the message names neither the block 'job' nor the fix"; fail=1 ;;
  esac
fi
"$bin" --write "$tmp/FORMATS.md" > /dev/null
if cmp -s "$src/api/FORMATS.md" "$tmp/FORMATS.md"; then
  echo "   ok: --write restores the document byte for byte"
else
  echo "   FAIL: --write did not restore the document"; fail=1
fi

echo "3. the daemon table shows the defaults landoptd --help prints"
help=$("$LANDOPT_BUILD_DIR/server/landoptd" --help)
for name in workers max_nodes max_wall_s; do
  flag=${name//_/-}
  def=$(printf '%s\n' "$help" | grep -A1 -- "--$flag " | sed -n 's/.*default \([^,]*\),.*/\1/p')
  row=$(grep "^| $name |" "$src/server/README.md" | cut -d'|' -f3 | tr -d ' ')
  echo "   $name: --help default $def, server/README.md $row"
  [ -n "$def" ] && [ "$def" = "$row" ] || { echo "   FAIL: $name differs"; fail=1; }
done

[ $fail -eq 0 ] && echo "test_doc_tables: all passed" || echo "test_doc_tables: FAILED"
exit $fail
