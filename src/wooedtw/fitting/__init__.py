"""What is fit from recordings, for an app and for the studies alike: joint weights
(`weights`: variance, CMA-ES, its search in `fixed_order`), templates of one's own
executions with their weights and onset factors (`own`), the choice of onset factors on
sessions with truth (`onsets`) and how a monitor does on such sessions (`live_metrics`).

It sits above `live` (the monitor it fits for) and below `study`: ``wooedtw
templates-from`` and the studies call the same functions, and an app that fits its own
templates never imports a study.
"""
