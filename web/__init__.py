"""The live-tuning web app (Viser): `sandbox serve`. The simulation package never imports from here.

    from web.app import App
    app = App("scenarios/group_b_open_ended.yaml", port=0).start()
    print(app.url)
"""
