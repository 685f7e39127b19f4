"""Tools and benchmarks run by hand (scripts/): each module has a main()."""
