"""Independent reference implementations the tests compare sphwarp with (NumPy, closed forms)."""
