# amcexercise.awk -v bones=A,B,... [-v frames=N] [-v amp=DEG] FILE.asf: an AMC
# motion for that ASF's body that exercises every degree of freedom of the
# listed bones in turn (a range-of-motion calibration take): each dof in
# its own N frames, one sine of amp degrees about a middle within its
# limits (amp narrowed to fit them), the listed bones' other dofs held at
# theirs, every other bone at 0 (as a CMU take holds its fixed channels, so
# the bones between sensors are the same body), the root still. Written here for the tests: a CMU subject's own range-of-motion
# take is not among the data.
function mid(lo, hi, a) { return lo + a > 0 ? lo + a : (hi - a < 0 ? hi - a : 0) }
{ sub(/\r$/, "") }
BEGIN {
    if (frames == "") frames = 120
    if (amp == "") amp = 35
    nb = split(bones, want, ",")
    for (i = 1; i <= nb; i++) use[want[i]] = 1
}
/^:bonedata/ { inb = 1; next }
/^:hierarchy/ { inb = 0 }
inb && $1 == "begin" { name = ""; nd = 0; lim = 0; next }
inb && $1 == "name" { name = $2; next }
inb && $1 == "dof" { nd = NF - 1; next }
inb && ($1 == "limits" || (lim > 0 && lim < nd && $1 ~ /^\(/)) {
    s = $0; sub(/^[ \t]*limits/, "", s); gsub(/[()]/, " ", s); split(s, v, " ")
    lim++; lo[name, lim] = v[1] + 0; hi[name, lim] = v[2] + 0; has[name, lim] = 1
    next
}
inb && $1 == "end" {
    if (nd > 0) { n++; bone[n] = name; ndof[name] = nd }
    next
}
END {
    pi = atan2(0, -1)
    print ":FULLY-SPECIFIED"
    print ":DEGREES"
    # the schedule: (bone, dof) pairs of the listed bones, in the ASF's order
    ns = 0
    for (i = 1; i <= n; i++)
        if (bone[i] in use)
            for (d = 1; d <= ndof[bone[i]]; d++) { ns++; sb[ns] = bone[i]; sd[ns] = d }
    for (i = 1; i <= n; i++)
        for (d = 1; d <= ndof[bone[i]]; d++) {
            b = bone[i]
            if (!((b, d) in has)) { lo[b, d] = -180; hi[b, d] = 180 }
            w = hi[b, d] - lo[b, d]
            a[b, d] = w / 2 < amp ? w / 2 : amp
            c[b, d] = mid(lo[b, d], hi[b, d], a[b, d])
        }
    k = 0
    for (s = 1; s <= ns; s++)
        for (f = 0; f < frames; f++) {
            k++
            print k
            print "root 0 17 0 0 0 0"
            for (i = 1; i <= n; i++) {
                b = bone[i]; line = b
                for (d = 1; d <= ndof[b]; d++) {
                    x = b in use ? c[b, d] : 0
                    if (b == sb[s] && d == sd[s]) x += a[b, d] * sin(2 * pi * f / frames)
                    line = line " " sprintf("%.6f", x)
                }
                print line
            }
        }
}
