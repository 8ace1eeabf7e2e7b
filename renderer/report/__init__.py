"""The error-against-run-time study behind `shaded report`."""
