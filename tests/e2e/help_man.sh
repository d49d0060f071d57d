#!/bin/sh
# e2e: every program's table of options (--list-options: the table its
# command line is parsed by and its --help printed from) and its man page's
# OPTIONS list the same options, so neither can drift from the other.
set -eu
. tests/e2e/lib.sh
# the program's table of options
from_table() {
    "$BIN/$1" --list-options | sort -u
}
# options of the --help text: the words starting with -- (or -h) that open
# an option line
from_help() {
    "$BIN/$1" --help | sed -n 's/^ \{1,\}\(-h, \)\{0,1\}\(--[a-z][a-z-]*\).*/\2/p' | sort -u
}
# options of the man page: the tag (the line after .TP) of each paragraph
# of the OPTIONS section, its first \-\-word
from_man() {
    awk '/^\.SH / { opts = ($0 ~ /^\.SH OPTIONS/) }
         opts && tag && match($0, /\\-\\-[a-z]([a-z]|\\-)*/) {
             w = substr($0, RSTART, RLENGTH)
             gsub(/\\-/, "-", w)
             print w
         }
         { tag = opts && ($0 ~ /^\.TP/) }' "$1" | sort -u
}
for page in man/*.[18]; do
    prog=$(basename "$page" | sed 's/\.[18]$//')
    [ -x "$BIN/$prog" ] || fail "$page: no program $prog"
    from_table "$prog" >"$tmp/$prog.table"
    from_help "$prog" >"$tmp/$prog.help"
    from_man "$page" >"$tmp/$prog.man"
    [ -s "$tmp/$prog.table" ] || fail "$prog --list-options lists no options"
    grep -q '^\.SH OPTIONS' "$page" || fail "$page has no OPTIONS section"
    if ! cmp -s "$tmp/$prog.table" "$tmp/$prog.man"; then
        diff "$tmp/$prog.table" "$tmp/$prog.man" | sed -n 's/^< /  only in the table: /p; s/^> /  only in the man page: /p' >&2
        fail "$prog: its table of options and $page list different options"
    fi
    # the help is printed from the table: a check of the printing
    cmp -s "$tmp/$prog.table" "$tmp/$prog.help" ||
        fail "$prog: --help does not show its table of options"
    ok "$prog: its table of options, --help and $page list the same $(wc -l <"$tmp/$prog.table") options"
done
