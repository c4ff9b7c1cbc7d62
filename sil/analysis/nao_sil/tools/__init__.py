"""Tools over runs: the LCM log reader, the plant map, the step check, the benches, summaries."""
