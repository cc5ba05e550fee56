#!/usr/bin/env bash
# Issue #12: nothing in `faac run` is allocated in proportion to the run's length. A 10 h run at
# 500 Hz (18 M cycles, one contact phase) goes through the run's own code (prepare: outputs and
# log writer; run_task; write_results: metrics read back from trace.csv, timing, figure) against
# an in-process robot (the paper's plant), and must stay under 100 MB peak RSS (VmHWM), with
# trace.mcap written beside the trace (issue 23: checked whole, begin and end magic). It writes
# a ~5 GB trace.csv and a ~7 GB trace.mcap in the temp folder and removes them. Release build; a few minutes on
# two cores (see docs/deploy.md, "The log"). FAAC_LONG_RUN_HOURS overrides the 10 h.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo test --release -p faac-cli --bin faac -- --ignored --exact --nocapture \
    cli::run::tests::long_run_stays_in_bounded_memory
