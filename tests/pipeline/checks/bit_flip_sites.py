# Called by test_bad_artifacts.sh: H5. Prints 13 seeded "dataset index bit" places to flip.
import sys, h5py, random
rng = random.Random(12)
with h5py.File(sys.argv[1], "r") as f:
    names = []
    f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) and o.size else None)
    for k in range(13):
        n = names[k % len(names)]
        d = f[n]
        print(n, rng.randrange(d.size), rng.randrange(8 * d.dtype.itemsize))
