# Google Benchmark binaries; `make bench` runs them and prints one table.
