"""The knowledge layer: domains and problems in SWI-Prolog, literals, the agent's vocabulary.

Nothing here knows a domain: every domain is a folder of logic files
(kb/README.md), loaded by `domain.Domain` into a Prolog module of its own
and asked through the predicates of midca/logic/pl/kb.pl.
"""
