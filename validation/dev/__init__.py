"""Development tools: benchmarks, the interop run, the README's generated blocks, the bad-input table."""
