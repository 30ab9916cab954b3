# No callbacks beyond graspal's own (best.ckpt, last.ckpt, early stopping, progress). Add some with
# callbacks=lr_monitor or callbacks=[lr_monitor,model_summary].
