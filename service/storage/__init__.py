"""What is kept.

The SQLite store and its files, scene files read from disk, the package's
data folders.
"""
