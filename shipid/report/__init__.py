"""Reports and figures.  The only layer of shipid that plots (matplotlib Figure objects, no pyplot, no backend selected)."""
