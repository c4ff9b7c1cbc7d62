"""Sweeps over many runs: the sweep file, the resolver, the runners (local pool, Dask), bisection."""
