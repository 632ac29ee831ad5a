"""The vehicle: hydrodynamic parameters and presets, the model (Fossen), current, the plant."""
