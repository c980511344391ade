"""The fuzz suite of test_fuzz.py, one module per input family."""
