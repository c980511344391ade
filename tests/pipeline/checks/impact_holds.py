# Called by test_extremes.sh: IMPACT_H5 CONDITION. Every float dataset of the impact artifact
# is finite, and CONDITION (Python on its root attributes a, series s, Hertz time tc) holds.
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
bad = []
def walk(name, obj):
    if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f" and not np.all(np.isfinite(obj[()])):
        bad.append(name)
f.visititems(walk)
a = f.attrs
s = {k: f["series/" + k][()] for k in f["series"]}
tc = float(a["hertz_contact_time_closed_form_s"])
ok = eval(sys.argv[2])
print(f"     non-finite datasets: {bad or 'none'}; end {a['end_reason']} at {a['end_time_s']*1e6:.1f} us, "
      f"Hertz t_c {tc*1e6:.1f} us, broken {int(a['n_broken'])}; condition {'holds' if ok else 'FAILS'}")
sys.exit(0 if ok and not bad else 1)
