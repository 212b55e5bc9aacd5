"""MDP terms: observations, rewards, terminations, commands, curriculum and events."""
