"""The exponential map and its inverse: tangent frames, the log map from distance fields, and geodesic
shooting.
"""
