"""What a run leaves and what is read back.

MCAP recordings and replay, pictures, robot programs, text formats for people.
"""
