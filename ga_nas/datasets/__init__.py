"""Datasets: tyre models, sampling designs, the vehicle model, and the data reader. A leaf package."""
