"""Explanation by abduction over ASP explanation patterns (arrives with the explanation issue)."""
