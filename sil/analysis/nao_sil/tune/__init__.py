"""Tuning the controller's gains with Optuna on the bench."""
