"""The blocks of the flat deck (:mod:`tadd_post.model.flat`), one module per group of stages:
:mod:`.setup` (options to the run folder), :mod:`.mill` (the mill, generation, consolidation),
:mod:`.stages` (spin-up, dehulling, end), :mod:`.common` (their shared writers)."""
