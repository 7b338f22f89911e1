"""Reference vectors for idim's unit tests, from scipy and statsmodels.

Run:  python3 tests/reference/make_vectors.py > tests/reference/vectors.json
Made with scipy 1.17.1, numpy 2.4.6, statsmodels 0.15.0 (Python 3.11). The versions are
written into the JSON. Every signal is deterministic (no random numbers), so the Rust
tests rebuild the inputs from the same formulas.
"""
import json

import numpy as np
import scipy
import scipy.signal as sg
import statsmodels
from statsmodels.stats.diagnostic import acorr_ljungbox
from statsmodels.tsa.ar_model import AutoReg


def test_signal(n):
    """x[k] = sin(0.01 k) + 0.3 sin(0.37 k) + 0.1 ((7919 k) mod 101) / 101."""
    k = np.arange(n)
    return np.sin(0.01 * k) + 0.3 * np.sin(0.37 * k) + 0.1 * ((7919 * k) % 101) / 101.0


out = {"versions": {"scipy": scipy.__version__, "numpy": np.__version__, "statsmodels": statsmodels.__version__}}

# Butterworth order 4 (transfer function), as MATLAB butter.
out["butter"] = []
for wn in (0.12, 0.2, 0.36):
    b, a = sg.butter(4, wn)
    out["butter"].append({"wn": wn, "b": b.tolist(), "a": a.tolist()})

# Chebyshev I order 8, 0.05 dB, edge 0.8/nd, as MATLAB decimate's filter.
out["cheby1"] = []
for nd in (3, 10):
    b, a = sg.cheby1(8, 0.05, 0.8 / nd)
    out["cheby1"].append({"nd": nd, "b": b.tolist(), "a": a.tolist()})

# filtfilt with MATLAB's pad length 3*(nfilt-1) = 12 (odd padding, lfilter_zi * x0).
x = test_signal(2000)
b, a = sg.butter(4, 0.12)
y = sg.filtfilt(b, a, x, padtype="odd", padlen=12)
out["filtfilt_butter_0p12"] = {"n": 2000, "y_head": y[:20].tolist(), "y_tail": y[-20:].tolist(), "y_mid": y[990:1010].tolist()}

# Decimate: sosfiltfilt of the Chebyshev with pad length 24, then MATLAB's phase (last sample kept).
for nd in (3, 10):
    sos = sg.cheby1(8, 0.05, 0.8 / nd, output="sos")
    yf = sg.sosfiltfilt(sos, x, padtype="odd", padlen=24)
    n_out = -(-len(x) // nd)
    start = nd - 1 - (nd * n_out - len(x))
    yd = yf[start::nd]
    out[f"decimate_{nd}"] = {"n": 2000, "start": int(start), "len": len(yd), "head": yd[:10].tolist(), "tail": yd[-10:].tolist()}

# Ljung-Box on the deterministic signal's first difference (statsmodels).
e = np.diff(test_signal(3001))
lb = acorr_ljungbox(e, lags=[20], model_df=0, return_df=True)
lb3 = acorr_ljungbox(e, lags=[20], model_df=3, return_df=True)
out["ljung_box"] = {
    "n": len(e),
    "q": float(lb["lb_stat"].iloc[0]),
    "p": float(lb["lb_pvalue"].iloc[0]),
    "p_model_df_3": float(lb3["lb_pvalue"].iloc[0]),
}

# AR(3) least squares (statsmodels AutoReg, no constant) of a deterministic series.
z = test_signal(4000)
z = z - z.mean()
res = AutoReg(z, lags=3, trend="n").fit()
out["autoreg_3"] = {"n": 4000, "params": res.params.tolist()}

# AR(2) D = [1, -1.5, 0.7] driven by unit white noise (numpy default_rng(12345)), 10 000
# samples after 200 of burn-in; statsmodels' AIC order selection over 1..10 on a common
# sample (hold_back = maxlag) and the refit of the chosen order.
from statsmodels.tsa.ar_model import ar_select_order

rng = np.random.default_rng(12345)
w = rng.standard_normal(10_200)
e2 = sg.lfilter([1.0], [1.0, -1.5, 0.7], w)[200:]
e2 = e2 - e2.mean()
sel = ar_select_order(e2, maxlag=10, ic="aic", trend="n")
order = int(max(sel.ar_lags)) if sel.ar_lags else 0
fit = AutoReg(e2, lags=order, trend="n").fit()
out["ar2_aic"] = {
    "series": [float(f"{v:.17g}") for v in e2],
    "order": order,
    "params": fit.params.tolist(),
    "bse": fit.bse.tolist(),
    "aic_by_order": {str(max(k) if k else 0): float(np.asarray(v).ravel()[0]) for k, v in sel.aic.items()},
}

print(json.dumps(out, indent=1))
