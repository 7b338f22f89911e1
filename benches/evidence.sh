#!/usr/bin/env bash
# Evidence for the AIV defaults (issue: noise-model schedule × slope alignment × friction).
# Prints the tables quoted in README.md ("Choosing the AIV defaults").
#   benches/evidence.sh [EMPS_DIR] [RUNS]
# Needs a release build (cargo build --release) and, for the real cross-test, the EMPS files.
set -euo pipefail
cd "$(dirname "$0")/.."
EMPS="${1:-../shared/emps}"
RUNS="${2:-200}"
IDIM=./target/release/idim
summary='import json,sys
d=json.load(sys.stdin)
for r in d["results"]:
    if r["method"]!="aiv": continue
    p=r["parameters"]
    cells=[]
    for k in ["M","Fv","Fc","Fv+","Fc+","Fv-","Fc-"]:
        if k in p: cells.append("%s %+.2f%% (%.2f)"%(k,p[k]["bias_pct"],p[k]["ratio"]))
    print("  %-5s AIV  %s  failed %d"%(r["setting"]," ".join(cells),r["failed"]["count"]))'
echo "== Monte Carlo, paper noise, $RUNS runs, both settings: bias % (predicted/empirical σ)"
for friction in symmetric asymmetric; do
  for schedule in every once; do
    for alignment in forward centred zoh; do
      echo "$friction / $schedule / $alignment"
      "$IDIM" montecarlo --runs "$RUNS" --noise paper --setting both --friction "$friction" \
        --noise-model "$schedule" --alignment "$alignment" --format json | python3 -c "$summary"
    done
  done
done
echo
echo "== Deterministic data (noise none, emps): AIV bias %, poor and good settings"
for noise in none emps; do
  "$IDIM" simulate --out /tmp/idim-evidence-$noise.csv --noise "$noise" >/dev/null 2>&1
  for schedule in every once; do
    for alignment in forward centred zoh; do
      for preset in good poor; do
        "$IDIM" identify /tmp/idim-evidence-$noise.csv --method aiv --preset "$preset" \
          --noise-model "$schedule" --alignment "$alignment" --format json | python3 -c "
import json,sys
r=json.load(sys.stdin)['results'][0]; t={'M':95.1089,'Fv':203.5034,'Fc':20.3935}
print('  %-4s %-5s %-7s %-4s '%('$noise','$schedule','$alignment','$preset') + ' '.join('%s %+.2f%%'%(k,100*(r['parameters'][k]['value']-t[k])/t[k]) for k in t) + '  lead %+.2f'%r['regressor_lead_samples'])"
      done
    done
  done
done
echo
if [ -f "$EMPS/DATA_EMPS.mat" ]; then
  echo "== Real data: identify on DATA_EMPS, cross-test on DATA_EMPS_PULSES (IDIM relative error %)"
  for friction in symmetric asymmetric; do
    offset=$([ "$friction" = symmetric ] && echo --offset || echo --no-offset)
    for schedule in every once; do
      for alignment in forward centred zoh; do
        "$IDIM" validate "$EMPS/DATA_EMPS.mat" --with "$EMPS/DATA_EMPS_PULSES.mat" --derivatives irwsm \
          --friction "$friction" $offset --noise-model "$schedule" --alignment "$alignment" --format json | python3 -c "
import json,sys
d=json.load(sys.stdin); r={x['method']:x for x in d['results']}
a,i=r['aiv'],r['iv']
pa,pi=a['parameters'],i['parameters']
diff=' '.join('%s %+.1f%%'%(k,100*(pa[k]['value']-pi[k]['value'])/abs(pi[k]['value'])) for k in pa)
print('  %-10s %-5s %-7s AIV-IV: %s | cross-test AIV %.2f%% IV %.2f%% | warnings %s'%('$friction','$schedule','$alignment',diff,a['idim_rel_error_pct'],i['idim_rel_error_pct'],','.join(w['code'] for w in a['warnings'])))"
      done
    done
  done
  "$IDIM" validate "$EMPS/DATA_EMPS.mat" --with "$EMPS/DATA_EMPS_PULSES.mat" --preset benchmark --method ls --format json \
    | python3 -c "import json,sys; print('  benchmark LS cross-test: %.4f%%'%json.load(sys.stdin)['results'][0]['idim_rel_error_pct'])"
fi
