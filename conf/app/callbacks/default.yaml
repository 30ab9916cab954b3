# No callbacks beyond those every train stage runs: Lightning's ModelCheckpoint (best.ckpt: the epoch of
# highest val_accuracy, the earlier of ties) and EarlyStopping (on val_accuracy, train.patience epochs), and
# graspal's last.ckpt (every train.checkpoint_every epochs and at the last), epochs.csv and progress. Add
# some with callbacks=lr_monitor or callbacks=[lr_monitor,model_summary], or your own with
# +callbacks.NAME._target_=….
