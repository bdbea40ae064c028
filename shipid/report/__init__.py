"""Reports and figures.  The only layer of shipid that plots (matplotlib, Agg backend)."""
