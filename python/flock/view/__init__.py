"""flock-view: a ground-station view of the flock's LCM traffic in the browser (docs/man/flock-view.1)."""
