"""The local region a polygon's exact distances are computed on: its bounds, certificate and growth."""
