# A real building plan (the Autonomy Lab's, as a Stage bitmap at 2.5 cm): rooms, doors and a
# corridor drawn as outlines, with free space outside the building that is no place to start.
name: autolab
map: ../../../shared/data/maps/stage_autolab.yaml
