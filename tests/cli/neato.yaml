# The Neato bag of ../shared/data/bags: its /scan laser, whose driver reports
# a dropped reading as +inf (about 340 of every 361), so those are skipped.
correction_sources:
  scan: {type: laser, topic: /scan, use_no_return: false}
