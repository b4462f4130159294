"""Infant studies: claims, a trial-level schema, reconstructed data, loaders, statistics, power."""
