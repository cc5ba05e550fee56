#!/usr/bin/env python3
"""The polishing pass of a `faac run` trace (every phase named polish*): the force's mean,
population STD, min and max, and the range of lambda_m3 and r_md over it. Compare with the study's
FAAC force STD after the dwell (polishing.csv of `faac study`, column force_std_n).

    python3 bench/polish_pass.py out/runs/<time>/trace.csv
"""
import csv,statistics,sys
r=[x for x in csv.DictReader(open(sys.argv[1])) if x['phase_name'].startswith('polish')]
f=[float(x['f']) for x in r]; lm=[float(x['lambda_m3']) for x in r]; rm=[float(x['r_md']) for x in r]
print(f"polish pass: {len(r)} cycles, F mean {statistics.fmean(f):.2f} N, STD {statistics.pstdev(f):.2f} N, min {min(f):.2f}, max {max(f):.2f}; lambda_m3 {min(lm):.3f}..{max(lm):.3f} kg; r_md {min(rm):.3f}..{max(rm):.3f}")
