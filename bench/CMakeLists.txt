# Benchmarks: runnable by anyone, never part of CI's pass/fail.
