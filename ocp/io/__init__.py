"""Files: OpenSim .sto/.mot tables and run directories."""
