# awk -F, -f compare_eval.awk A.csv B.csv: two `kata eval --out` files of the same take,
# row by row (tools/cross-check.sh). The measured columns (estimate, score,
# pose_error_mm) may differ by one step of their last printed digit (0.001 for an
# estimate written 12.345): two machines' floating point may round a value either side
# of a printed digit, and no further. Every other column (frame, motion, primitive,
# actor frame, flags, truth) must be the same text. Prints each difference (at most 10)
# and a summary line; exits 1 when any row differs beyond that.
FNR == 1 {
  if (NR == 1) {
    for (i = 1; i <= NF; i++) tolerant[i] = ($i == "estimate" || $i == "score" || $i == "pose_error_mm")
    header = $0
  } else if ($0 != header) {
    print "the headers differ: " header " / " $0
    bad++
  }
  next
}
NR == FNR { first[FNR] = $0; rows = FNR - 1; next }
{
  if (!(FNR in first)) { print "row " FNR " only in the second file"; bad++; next }
  compared++
  n = split(first[FNR], a, ",")
  if (n != NF) { report("field count " n " / " NF); next }
  same = ($0 == first[FNR])
  for (i = 1; i <= NF; i++) {
    if (a[i] == $i) continue
    if (!tolerant[i] || a[i] == "" || $i == "") { report("column " i ": " a[i] " / " $i); break }
    d = a[i] - $i; if (d < 0) d = -d
    if (d > largest) largest = d
    if (d > last_digit_step(a[i]) * 1.000001) { report("column " i ": " a[i] " / " $i); break }
  }
  if (same) identical++
}
function last_digit_step(text,   dot) {
  dot = index(text, ".")
  return dot == 0 ? 1 : 10 ^ -(length(text) - dot)
}
function report(what) {
  bad++
  if (bad <= 10) print "row " FNR ": " what
}
END {
  if (compared < rows) { print (rows - compared) " rows only in the first file"; bad++ }
  printf "%d rows: %d identical, %d differ beyond a last printed digit (largest difference %g)\n", compared, identical, bad + 0, largest + 0
  exit bad > 0
}
