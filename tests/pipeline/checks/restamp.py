# Called by test_verify.sh: re-stamps a chain of artifacts (see the call).
import sys, h5py
sys.path.insert(0, sys.argv[1])
from artifact_lib import content_hash
agg, spec = sys.argv[2], sys.argv[3]
with h5py.File(agg, 'r+') as f:
    f['provenance'].attrs['code_version'] = 'other-code-version'
h = content_hash(agg)
with h5py.File(agg, 'r+') as f:
    f['provenance'].attrs['content_hash'] = h
with h5py.File(spec, 'r+') as f:
    p = f['provenance'].attrs
    p['inputs'] = ''.join(f'{h}  {line.split()[1]}\n' for line in p['inputs'].splitlines())
h = content_hash(spec)
with h5py.File(spec, 'r+') as f:
    f['provenance'].attrs['content_hash'] = h
