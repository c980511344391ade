# Called by test_impact.sh: IMPACT_H5. The quiet time is 0.5 Hertz contact times and the
# stop rule used it.
import sys, h5py
f = h5py.File(sys.argv[1], "r"); a = f.attrs
q, tc = a["quiet_time_s"], a["hertz_contact_time_closed_form_s"]
breaks = f["breaks/time_s"][()]
last = max(a["first_contact_time_s"], breaks.max() if breaks.size else 0.0)
quiet_end = a["end_time_s"] - last >= q * (1 - 1e-9) and a["end_time_s"] - last < q + 2 * a["dt_s"]
print(f"    quiet {q*1e6:.3f} us = {q/tc:.12f} t_c; end {a['end_time_s']*1e6:.2f} us ({a['end_reason'].decode() if isinstance(a['end_reason'], bytes) else a['end_reason']}), last activity {last*1e6:.2f} us")
reason = a["end_reason"].decode() if isinstance(a["end_reason"], bytes) else a["end_reason"]
sys.exit(0 if abs(q / tc - 0.5) < 1e-12 and (reason == "max_time" or quiet_end) else 1)
