"""A small grammar for tabletop instructions: verbs, object references and spatial qualifiers.

``parser.parse_instruction`` turns free text into ``Intent`` clauses (verb, object reference,
destination reference and relation, shape, direction) using the ``lexicon``'s tables;
``references.resolve`` picks the scene object a reference means.
"""
