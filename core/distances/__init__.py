"""Exact geodesic distance fields (pygeodesic's MMP, made safe) and the worker processes that run them."""
