#!/usr/bin/env bash
# The compact form of a validation campaign that the repository keeps, from its store:
#
#     scripts/validation-export.sh STORE CAMPAIGN OUT [SWEEP]
#
# writes into OUT (created if missing) the campaign's CSV export of jobs and samples
# (`sweep export --csv --tables jobs,samples`), each job's D_f by sample (d_f_by_sample.csv:
# job_id, data) and the two largest cluster masses of every sample (largest_two.csv:
# job_id, t, m1, m2; scripts/largest_two.sql with CAMPAIGN in place). SWEEP is the binary
# (default: `sweep` on the PATH). The scripts beside this one (against-n.py, percolation.py,
# emergence.py) read OUT.
set -euo pipefail
if [ $# -lt 3 ]; then
    sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
store=$1 campaign=$2 out=$3 sweep=${4:-sweep}
here=$(cd "$(dirname "$0")" && pwd)
case $campaign in
    *[!A-Za-z0-9._-]*) echo "campaign name '$campaign': only letters, digits, '.', '_' and '-' here" >&2; exit 2 ;;
esac
mkdir -p "$out"
"$sweep" export --db "$store" --campaign "$campaign" --csv --tables jobs,samples --out "$out"
"$sweep" query --db "$store" --csv "select d.job_id, d.data from distributions d
    join campaign_jobs cj on cj.job_id = d.job_id
    where cj.campaign = '$campaign' and d.kind = 'd_f_by_sample' order by d.job_id" \
    > "$out/d_f_by_sample.csv"
"$sweep" query --db "$store" --csv "$(sed "s/'CAMPAIGN'/'$campaign'/" "$here/largest_two.sql")" \
    > "$out/largest_two.csv"
echo "$out: $(($(wc -l < "$out/jobs.csv") - 1)) jobs, $(($(wc -l < "$out/samples.csv") - 1)) samples" >&2
