"""PyTorch macro-action learners; they use only the public API of ``twin``."""
