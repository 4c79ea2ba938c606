"""The two-track vehicle model and the manoeuvre datasets."""
