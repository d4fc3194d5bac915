"""What a run is, and how runs are configured, trained, evaluated and executed."""
