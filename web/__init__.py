"""The live-tuning web app (Viser): `sandbox serve`. The simulation package never imports from here.

    from web.app import App
    app = App("scenarios/group_b_open_ended.yaml", port=0).start()
    print(app.url)

web/session.py holds the runs and the command queue (no Viser: tests drive it directly), web/pacer.py
the clock and the simulation thread's frame loop, web/app.py the Viser side (scene, plots, controls).
"""
