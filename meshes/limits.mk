# generated from postproc/tadd_post/model/experiment.toml by python -m tadd_post.model (make model); do not edit.
# The most cups a mill has (the model's cup{k} option, its max): make meshes refuses more, and
# so does the deck (decks/in.tadd).
MAX_CUPS := 12
