"""The paper's facts, the configuration and the utilities every layer uses."""
