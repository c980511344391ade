# Called by test_slurm.sh (manifest), in a run folder: ARTIFACT_CHECKS_PY. Prints
# "path stored-hash recomputed-hash" per artifact and "path sha256" per parameter stamp.
import glob, hashlib, importlib.util, sys
import h5py
spec = importlib.util.spec_from_file_location("artifact_checks", sys.argv[1])
ac = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ac)
for p in sorted(glob.glob("data/**/*.h5", recursive=True)):
    with h5py.File(p, "r") as f:
        stored = f["provenance"].attrs["content_hash"]
    print(p, stored, ac.content_hash(p))
for p in sorted(glob.glob("data/**/params/*.toml", recursive=True)):
    print(p, hashlib.sha256(open(p, "rb").read()).hexdigest())
