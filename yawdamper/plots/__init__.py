"""Plot functions (the only modules that import matplotlib).

Every function takes result objects and an optional ``ax`` and returns its artists.
"""
