"""Actuation: thruster layouts (TCM), allocation, thruster and actuator models."""
