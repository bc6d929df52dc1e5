# Default run of the wooedtw workflow (see config/README.md).
bench:
  # small sizes instead of the 600-frame reference of the speed targets
  quick: false
