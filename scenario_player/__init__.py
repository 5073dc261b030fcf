"""Scenario files and the player node that plays their timed command events."""
