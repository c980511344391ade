# Called by test_impact.sh: A_H5 B_H5. Every dataset and attribute of two artifacts is
# identical, except the creation time.
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
bad = []
def attrs(o):
    return {k: v for k, v in o.attrs.items() if k != "created_utc"}
def walk(name, obj):
    other = b.get(name)
    if other is None:
        bad.append(f"{name} missing"); return
    if isinstance(obj, h5py.Dataset):
        x, y = obj[()], other[()]
        if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
            bad.append(f"{name} differs")
    ax, ay = attrs(obj), attrs(other)
    if set(ax) != set(ay) or any(np.asarray(ax[k]).tobytes() != np.asarray(ay[k]).tobytes() for k in ax):
        bad.append(f"attributes of {name} differ")
a.visititems(walk)
if attrs(a) != attrs(b): bad.append("root attributes differ")
n = [0]
a.visit(lambda _: n.__setitem__(0, n[0] + 1))
print(f"    compared {n[0]} objects: {'identical' if not bad else bad[:5]}")
sys.exit(1 if bad else 0)
