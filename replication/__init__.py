"""Reference replication of Grzyb, Castelló & del Pobil, "Reachable by walking" (RobotDoC 2012)."""
__version__ = "0.3.0"
