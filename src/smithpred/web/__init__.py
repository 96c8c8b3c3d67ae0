"""The designer in the browser (``smithpred serve``): a local web page over a JSON API that
speaks arm documents, with exact delays in every plot and the CLI's exact margins.

Optional: needs the ``web`` extra (``pip install smithpred[web]``: FastAPI, uvicorn and the
``plotly`` package, whose bundled ``plotly.min.js`` the page loads from the server, so nothing
comes from the network). Nothing else in smithpred imports this package.
"""
