"""Executing plans under fuller physics: MuJoCo (the paper used a real robot)."""
