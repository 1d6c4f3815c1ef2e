"""What follows a run: comparing experiments, animating a result or a saved folder."""
